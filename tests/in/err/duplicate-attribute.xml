<!--
  duplicate-attribute: an attribute given twice on one element is not
  well-formed XML. Error: duplicate attribute `fov` on `camera`.
-->
<scene>
  <camera fov="40" fov="50"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
