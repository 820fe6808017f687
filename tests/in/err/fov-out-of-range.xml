<!--
  fov-out-of-range: fov is the full vertical angle, 0 < fov < 180. Error:
  fov="180" (excluded).
-->
<scene>
  <camera fov="180"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
