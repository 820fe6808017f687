<!--
  polygon-two-vertices: a polygon needs at least 3 vertices. Error: polygon
  with 2 vertices.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <polygon><vertex v="1 -1 3"/><vertex v="-1 -1 3"/></polygon>
  </triangleMesh>
</scene>
