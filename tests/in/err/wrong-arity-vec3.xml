<!--
  wrong-arity-vec3: a vec3d takes 1 or 3 numbers; v="1 -1" has 2. Error on
  the first vertex: expected 1 or 3 numbers for `v`, found 2.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
