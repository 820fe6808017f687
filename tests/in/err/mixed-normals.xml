<!--
  mixed-normals: within one face either every vertex has `n` or none has.
  Error: triangle where 2 of 3 vertices have `n`.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3" n="0 0 -1"/><vertex v="-1 -1 3" n="0 0 -1"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
