<!--
  unknown-attribute: `zoom` is not an attribute of <camera>. Error: unknown
  attribute `zoom` on `camera` (the camera's attributes: eye, view, up, fov,
  width, height, auto).
-->
<scene>
  <camera fov="40" zoom="2"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
