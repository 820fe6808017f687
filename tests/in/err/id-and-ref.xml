<!--
  id-and-ref: an element has either an id or a ref (or neither), never both.
  Error: `sceneGraphNode` has both `id` and `ref`.
-->
<scene>
  <sceneGraphNode id="a">
    <triangleMesh><material><diffuse><albedo value="0.5"/></diffuse></material><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
  </sceneGraphNode>
  <sceneGraphNode id="b" ref="a"/>
</scene>
