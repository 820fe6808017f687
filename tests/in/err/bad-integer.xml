<!--
  bad-integer: width is a base-10 integer; "256.0" is not one. Error:
  expected an integer for `width` on `camera`.
-->
<scene>
  <camera width="256.0"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
