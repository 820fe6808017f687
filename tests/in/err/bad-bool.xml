<!--
  bad-bool: a bool is exactly `true` or `false`. Error: `auto="yes"` on
  `camera`: expected `true` or `false`.
-->
<scene>
  <camera auto="yes"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
