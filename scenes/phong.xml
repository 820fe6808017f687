<!--
  phong.xml: the normalised modified Phong BSDF with three sharpness
  exponents, 5 (broad sheen), 50 and 500 (tight highlight), left to right,
  on three upright tori lit by a point light. Pure phong, no diffuse part.
  Default renderer (raycasting: direct light only).
-->
<scene>
  <camera eye="0 1.2 8" view="0 -0.05 -1" fov="35" width="192" height="96"/>
  <light type="point" position="0 4 6" power="900"/>

  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <polygon><vertex v="-6 0 -3"/> <vertex v="-6 0 3"/> <vertex v="6 0 3"/> <vertex v="6 0 -3"/></polygon>
  </triangleMesh>

  <sceneGraphNode>
    <transformation><translation offset="-2.8 1.35 0"/><rotationX angle="90"/></transformation>
    <triangleMesh filename="assets/torus.obj">
      <material><phong><albedo value="0.9 0.6 0.2"/><sharpness value="5"/></phong></material>
    </triangleMesh>
  </sceneGraphNode>
  <sceneGraphNode>
    <transformation><translation offset="0 1.35 0"/><rotationX angle="90"/></transformation>
    <triangleMesh filename="assets/torus.obj">
      <material><phong><albedo value="0.9 0.6 0.2"/><sharpness value="50"/></phong></material>
    </triangleMesh>
  </sceneGraphNode>
  <sceneGraphNode>
    <transformation><translation offset="2.8 1.35 0"/><rotationX angle="90"/></transformation>
    <triangleMesh filename="assets/torus.obj">
      <material><phong><albedo value="0.9 0.6 0.2"/><sharpness value="500"/></phong></material>
    </triangleMesh>
  </sceneGraphNode>
</scene>
