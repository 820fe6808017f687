<!--
  wrong-arity-vec2: a vec2d takes 1 or 2 numbers; t="0 0 0" has 3. Error on
  the first vertex: expected 1 or 2 numbers for `t`, found 3.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3" t="0 0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
