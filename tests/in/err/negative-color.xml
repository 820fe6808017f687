<!--
  negative-color: colours are linear RGB and must be >= 0. Error: negative
  component in `value` of `albedo` (0.5 -0.1 0.5).
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5 -0.1 0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
