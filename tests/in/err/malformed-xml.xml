<!--
  malformed-xml: the <triangleMesh> is never closed. Error: malformed XML
  (expected `</triangleMesh>`, found `</scene>`), with line and column.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
</scene>
