<!--
  light-directional.xml: a directional light (direction = where the light
  travels, power = irradiance on a surface facing it) casting a long hard
  shadow of a box. direction is deliberately not unit length: only its
  direction matters. Irradiance on the floor: 2 * cos(angle to the vertical).
-->
<scene>
  <camera eye="0 3 7" view="0 -0.45 -1" fov="40" width="160" height="120"/>
  <light type="directional" direction="2 -1.5 -1" power="2 1.9 1.7"/>

  <triangleMesh>
    <material><diffuse><albedo value="0.8"/></diffuse></material>
    <polygon><vertex v="-4 0 -3"/> <vertex v="-4 0 3"/> <vertex v="4 0 3"/> <vertex v="4 0 -3"/></polygon>
  </triangleMesh>

  <sceneGraphNode>
    <transformation><translation offset="-1 0.75 0"/><scale scale="0.6 1.5 0.6"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.2 0.5 0.8"/></diffuse></material>
      <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
    </triangleMesh>
  </sceneGraphNode>
</scene>
