<!--
  self-ref: the node "a" refs itself. Error: reference cycle `a -> a`.
-->
<scene>
  <sceneGraphNode id="a">
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangleMesh><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
    <sceneGraphNode ref="a"/>
  </sceneGraphNode>
</scene>
