<!--
  cycle: "a" instances "b" and "b" instances "a": instancing would never end.
  Error: reference cycle, printed as `a -> b -> a` (or, starting from b,
  `b -> a -> b`), naming the file and line of the closing ref.
-->
<scene>
  <sceneGraphNode id="a">
    <sceneGraphNode ref="b"/>
  </sceneGraphNode>
  <sceneGraphNode id="b">
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangleMesh><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
    <sceneGraphNode ref="a"/>
  </sceneGraphNode>
</scene>
