<!--
  cycle-through-child: the node "a" contains the node "b" (a child, not a
  ref), and "b" refs its own ancestor "a". Error: reference cycle
  `a -> b -> a`.
-->
<scene>
  <sceneGraphNode id="a">
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangleMesh><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
    <sceneGraphNode id="b">
      <transformation><translation offset="0 0 1"/></transformation>
      <sceneGraphNode ref="a"/>
    </sceneGraphNode>
  </sceneGraphNode>
</scene>
