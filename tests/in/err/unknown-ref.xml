<!--
  unknown-ref: ref="tabel" names no sceneGraphNode. Error: unknown
  sceneGraphNode `tabel`, did you mean `table`?
-->
<scene>
  <sceneGraphNode id="table">
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangleMesh><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
  </sceneGraphNode>
  <sceneGraphNode>
    <transformation><translation offset="0 0 2"/></transformation>
    <sceneGraphNode ref="tabel"/>
  </sceneGraphNode>
</scene>
