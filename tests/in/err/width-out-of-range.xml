<!--
  width-out-of-range: width and height must be in 1..=16384. Two errors,
  both reported: width="0" and height="20000".
-->
<scene>
  <camera width="0" height="20000"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
