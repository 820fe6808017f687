<!--
  forward-ref: references may point forward. The sceneGraphNode ref="later"
  and the material ref="paint" both come before their definitions. Expect
  no error and no warning; the triangle is rendered twice: once through the
  ref (translated by 0 0 1, so at z = 4) and once where "later" stands
  (z = 3), both with the material "paint".
-->
<scene>
  <sceneGraphNode>
    <transformation><translation offset="0 0 1"/></transformation>
    <sceneGraphNode ref="later"/>
  </sceneGraphNode>
  <sceneGraphNode id="later">
    <triangleMesh>
      <material ref="paint"/>
      <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
    </triangleMesh>
  </sceneGraphNode>
  <material id="paint"><diffuse><albedo value="0.2 0.4 0.8"/></diffuse></material>
</scene>
