<!--
  ref-wrong-kind: ids live in one namespace per element kind. "box" is a
  triangleMesh, so a sceneGraphNode ref="box" finds nothing. Error: unknown
  sceneGraphNode `box` (ideally noting that a triangleMesh `box` exists).
-->
<scene>
  <triangleMesh id="box">
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
  <sceneGraphNode ref="box"/>
</scene>
