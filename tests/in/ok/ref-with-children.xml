<!--
  ref-with-children: an element with a ref instances the named element; its
  other children (and attributes) are ignored, with a warning. The
  sceneGraphNode ref="tri" has a <transformation> and a <material> child
  and the material ref="grey" has a <diffuse> child: all ignored. Expected:
  two warnings; two identical grey triangles at z = 3 (the definition and
  the instance: no translation, no red).
-->
<scene>
  <material id="grey"><diffuse><albedo value="0.5"/></diffuse></material>
  <sceneGraphNode>
    <material ref="grey"><diffuse><albedo value="1 0 0"/></diffuse></material>
    <sceneGraphNode id="tri">
      <triangleMesh><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
    </sceneGraphNode>
  </sceneGraphNode>
  <sceneGraphNode>
    <material ref="grey"/>
    <sceneGraphNode ref="tri">
      <transformation><translation offset="5 0 0"/></transformation>
      <material><diffuse><albedo value="1 0 0"/></diffuse></material>
    </sceneGraphNode>
  </sceneGraphNode>
</scene>
