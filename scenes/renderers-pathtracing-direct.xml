<!--
  renderers-pathtracing-direct.xml: renderer type="pathtracing" with
  directOnly="true": emission + direct light only, with multiple importance
  sampling of light and BSDF (Mitsuba's "direct" integrator). A white box
  beside a red wall under an area light: the shadows are soft, but the floor
  next to the red wall shows no red colour bleeding and shadowed areas are
  black (no indirect light). samplesPerPixel="16".
-->
<scene>
  <camera eye="0 2.2 6" view="0 -0.3 -1" fov="40" width="160" height="120"/>
  <renderer type="pathtracing" directOnly="true" samplesPerPixel="16"/>
  <light type="area" power="50">
    <material><diffuse><albedo value="0.8"/></diffuse></material>
    <triangleMesh>
      <polygon><vertex v="-0.5 3 -0.5"/> <vertex v="0.5 3 -0.5"/> <vertex v="0.5 3 0.5"/> <vertex v="-0.5 3 0.5"/></polygon>
    </triangleMesh>
  </light>

  <triangleMesh>
    <material><diffuse><albedo value="0.8"/></diffuse></material>
    <polygon><vertex v="-3 0 -3"/> <vertex v="-3 0 3"/> <vertex v="3 0 3"/> <vertex v="3 0 -3"/></polygon>
  </triangleMesh>
  <triangleMesh>
    <material><diffuse><albedo value="0.8 0.1 0.1"/></diffuse></material>
    <!-- red wall at x = -2, facing +x -->
    <polygon><vertex v="-2 0 -3"/> <vertex v="-2 3 -3"/> <vertex v="-2 3 3"/> <vertex v="-2 0 3"/></polygon>
  </triangleMesh>

  <sceneGraphNode>
    <transformation><translation offset="0.5 0.5 0"/><rotationY angle="-20"/></transformation>
    <triangleMesh>
      <material>
        <diffuse><albedo value="0.6"/></diffuse>
        <phong><albedo value="0.3"/><sharpness value="100"/></phong>
      </material>
      <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
    </triangleMesh>
  </sceneGraphNode>
</scene>
