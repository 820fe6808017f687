<!--
  nested-instancing: instances of instances. "one" holds one triangle;
  "two" places "one" twice (x -1 and x +1); the anonymous node at the end
  places "two" twice (y -1.5 and y +1.5). Elements with an id are also
  rendered where they stand, so the flattened scene has 1 ("one") + 2
  ("two") + 4 (the two copies of "two") = 7 triangles, all with the
  material bound at the top of each placement (grey).
-->
<scene>
  <material id="grey"><diffuse><albedo value="0.5"/></diffuse></material>
  <sceneGraphNode>
    <material ref="grey"/>
    <sceneGraphNode id="one">
      <triangleMesh>
        <triangle><vertex v="0.5 -0.5 5"/><vertex v="-0.5 -0.5 5"/><vertex v="0 0.5 5"/></triangle>
      </triangleMesh>
    </sceneGraphNode>
    <sceneGraphNode id="two">
      <sceneGraphNode>
        <transformation><translation offset="-1 0 0"/></transformation>
        <sceneGraphNode ref="one"/>
      </sceneGraphNode>
      <sceneGraphNode>
        <transformation><translation offset="1 0 0"/></transformation>
        <sceneGraphNode ref="one"/>
      </sceneGraphNode>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><translation offset="0 -1.5 0"/></transformation>
      <sceneGraphNode ref="two"/>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><translation offset="0 1.5 0"/></transformation>
      <sceneGraphNode ref="two"/>
    </sceneGraphNode>
  </sceneGraphNode>
</scene>
