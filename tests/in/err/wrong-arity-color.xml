<!--
  wrong-arity-color: a color takes 1 or 3 numbers; "0.5 0.5 0.5 1" has 4
  (there is no alpha). Error: expected 1 or 3 numbers for `value` on
  `albedo`, found 4.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5 0.5 0.5 1"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
