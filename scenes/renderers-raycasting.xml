<!--
  renderers-raycasting.xml: renderer type="raycasting" (also the default).
  One ray per pixel centre, no antialiasing (hard, jagged edges), direct
  light only: the point light gives a hard shadow, the area light one
  shadow ray per pixel (a noisy soft shadow). The floor is glossy phong but
  reflects nothing but the lights: no reflection rays are traced.
-->
<scene>
  <camera eye="0 2.5 6" view="0 -0.4 -1" fov="40" width="160" height="120"/>
  <renderer type="raycasting"/>
  <light type="point" position="-2 3 2" power="200"/>
  <light type="area" power="40">
    <triangleMesh>
      <polygon><vertex v="1 3 -0.5"/> <vertex v="2 3 -0.5"/> <vertex v="2 3 0.5"/> <vertex v="1 3 0.5"/></polygon>
    </triangleMesh>
  </light>

  <triangleMesh>
    <material>
      <diffuse><albedo value="0.5"/></diffuse>
      <phong><albedo value="0.4"/><sharpness value="300"/></phong>
    </material>
    <polygon><vertex v="-4 0 -3"/> <vertex v="-4 0 3"/> <vertex v="4 0 3"/> <vertex v="4 0 -3"/></polygon>
  </triangleMesh>

  <sceneGraphNode>
    <transformation><translation offset="0 0.5 0"/><rotationY angle="35"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.3 0.6 0.3"/></diffuse></material>
      <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
    </triangleMesh>
  </sceneGraphNode>
</scene>
