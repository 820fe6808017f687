<!--
  bad-float: fov is a float; "sixty" is not a number. Error: expected a
  number for `fov` on `camera`.
-->
<scene>
  <camera fov="sixty"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
