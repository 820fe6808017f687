<!--
  renderers-recursive.xml: renderer type="recursiveRaytracing" with
  maxDepth="4" and samplesPerPixel="4" (jittered, antialiased). Two
  near-mirror phong walls (sharpness 5000) face each other across a box:
  the box repeats in the walls, and the repetitions stop after 4 bounces
  (maxDepth counts the surface hits after the first). Diffuse
  interreflection is not traced, so there is no colour bleeding.
-->
<scene>
  <camera eye="0.6 1.6 6" view="-0.15 -0.15 -1" fov="45" width="160" height="120"/>
  <renderer type="recursiveRaytracing" maxDepth="4" samplesPerPixel="4"/>
  <light type="point" position="0 3.5 2" power="300"/>
  <material id="mirror"><phong><albedo value="0.9"/><sharpness value="5000"/></phong></material>

  <triangleMesh>
    <material><diffuse><albedo value="0.7"/></diffuse></material>
    <polygon><vertex v="-2.5 0 -3"/> <vertex v="-2.5 0 3"/> <vertex v="2.5 0 3"/> <vertex v="2.5 0 -3"/></polygon>
  </triangleMesh>

  <triangleMesh>
    <material ref="mirror"/>
    <!-- x = -2.5 facing +x, and x = 2.5 facing -x -->
    <polygon><vertex v="-2.5 0 -3"/> <vertex v="-2.5 2.5 -3"/> <vertex v="-2.5 2.5 3"/> <vertex v="-2.5 0 3"/></polygon>
    <polygon><vertex v="2.5 0 -3"/> <vertex v="2.5 0 3"/> <vertex v="2.5 2.5 3"/> <vertex v="2.5 2.5 -3"/></polygon>
  </triangleMesh>

  <sceneGraphNode>
    <transformation><translation offset="0 0.4 -0.5"/><rotationY angle="25"/><scale scale="0.8"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.8 0.2 0.1"/></diffuse></material>
      <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
    </triangleMesh>
  </sceneGraphNode>
</scene>
