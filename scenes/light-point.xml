<!--
  light-point.xml: a point light (position, power) above a box on a floor,
  with the default attenuation (0 0 1, physical inverse square).
  Irradiance under the light at distance 3: E = power / (4 pi) / 9 = 2.65.
  No <renderer>: the default raycasting renderer (hard shadows).
-->
<scene>
  <camera eye="0 2 6" view="0 -0.3 -1" fov="40" width="160" height="120"/>
  <light type="point" position="1 3 1" power="300"/>

  <!-- floor, 6 x 6 at y = 0, facing up -->
  <triangleMesh>
    <material><diffuse><albedo value="0.8"/></diffuse></material>
    <polygon><vertex v="-3 0 -3"/> <vertex v="-3 0 3"/> <vertex v="3 0 3"/> <vertex v="3 0 -3"/></polygon>
  </triangleMesh>

  <!-- unit box standing on the floor -->
  <sceneGraphNode>
    <transformation><translation offset="0 0.5 0"/><rotationY angle="30"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.8 0.4 0.1"/></diffuse></material>
      <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
    </triangleMesh>
  </sceneGraphNode>
</scene>
