<!--
  duplicate-id: two sceneGraphNodes have the id "a". Error at the second
  one (line 10): duplicate sceneGraphNode id `a`, pointing at the first
  (line 7).
-->
<scene>
  <sceneGraphNode id="a">
    <triangleMesh><material><diffuse><albedo value="0.5"/></diffuse></material><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
  </sceneGraphNode>
  <sceneGraphNode id="a">
    <triangleMesh><material><diffuse><albedo value="0.5"/></diffuse></material><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
  </sceneGraphNode>
</scene>
