<!--
  triangle-four-vertices: a <triangle> has exactly 3 vertices (use <polygon>
  for more). Error: triangle with 4 vertices. (My reading: the format says
  a triangle "can have multiple occurances of a vertex", but a 4-vertex
  triangle is surely a mistake; SEMANTICS does not say.)
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="-1 1 3"/><vertex v="1 1 3"/></triangle>
  </triangleMesh>
</scene>
