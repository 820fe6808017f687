<!--
  transform-order: inside one <transformation> the children multiply left
  to right, M = translation * rotationZ, applied to column vectors: the
  rotation acts on the points first. rotationZ 90 is counter-clockwise
  seen from +z (right-hand rule): (1,0,0) -> (0,1,0).
  Expected baked vertices:
    (1,0,3) -> (0,1,3)  -> (2,1,3)
    (0,1,3) -> (-1,0,3) -> (1,0,3)
    (0,0,3) -> (0,0,3)  -> (2,0,3)
  (The wrong order, rotationZ * translation, would give (0,3,3), (-1,2,3),
  (0,2,3).)
-->
<scene>
  <sceneGraphNode>
    <transformation><translation offset="2 0 0"/><rotationZ angle="90"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.5"/></diffuse></material>
      <triangle><vertex v="1 0 3"/><vertex v="0 1 3"/><vertex v="0 0 3"/></triangle>
    </triangleMesh>
  </sceneGraphNode>
</scene>
