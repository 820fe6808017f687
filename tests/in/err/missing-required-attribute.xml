<!--
  missing-required-attribute: a vertex needs its position `v`. Error on the
  third vertex: missing required attribute `v` on `vertex`.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3" n="0 0 -1"/><vertex v="-1 -1 3" n="0 0 -1"/><vertex n="0 0 -1"/></triangle>
  </triangleMesh>
</scene>
