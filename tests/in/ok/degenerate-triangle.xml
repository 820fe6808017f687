<!--
  degenerate-triangle: zero-area triangles are dropped with ONE warning that
  counts them. Two of the three triangles have zero area (three collinear
  vertices; a repeated vertex). Expected: one warning mentioning 2 dropped
  triangles, and one triangle kept.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
    <triangle><vertex v="0 0 3"/><vertex v="1 1 3"/><vertex v="2 2 3"/></triangle>
    <triangle><vertex v="0 0 3"/><vertex v="1 0 3"/><vertex v="1 0 3"/></triangle>
  </triangleMesh>
</scene>
