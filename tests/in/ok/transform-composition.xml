<!--
  transform-composition: a node's local matrix is the product of its
  <transformation> children in document order, and world = parent world *
  local. Triangle 1: two <transformation>s on one node (translation 2 0 0,
  then rotationZ 90). Triangle 2: translation on the parent node, rotationZ
  90 on the child node, and an identity (rotationZ 0) on the mesh itself.
  Both must bake like transform-order.xml (up to rounding): (2,1,3),
  (1,0,3), (2,0,3).
-->
<scene>
  <sceneGraphNode>
    <transformation><translation offset="2 0 0"/></transformation>
    <transformation><rotationZ angle="90"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.5"/></diffuse></material>
      <triangle><vertex v="1 0 3"/><vertex v="0 1 3"/><vertex v="0 0 3"/></triangle>
    </triangleMesh>
  </sceneGraphNode>
  <sceneGraphNode>
    <transformation><translation offset="2 0 0"/></transformation>
    <sceneGraphNode>
      <transformation><rotationZ angle="90"/></transformation>
      <triangleMesh>
        <transformation><rotationZ angle="0"/></transformation>
        <material><diffuse><albedo value="0.5"/></diffuse></material>
        <triangle><vertex v="1 0 3"/><vertex v="0 1 3"/><vertex v="0 0 3"/></triangle>
      </triangleMesh>
    </sceneGraphNode>
  </sceneGraphNode>
</scene>
