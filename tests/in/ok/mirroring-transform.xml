<!--
  mirroring-transform: scale -1 1 1 has det < 0, which would turn the
  triangle's winding around. The compiler swaps two vertices of each
  triangle so that the front face stays the front face. Input triangle:
  (1,-1,3) (-1,-1,3) (0,1,3), geometric normal (0,0,-1), facing the camera,
  with vertex normals (0,0,-1). Expected after baking: positions
  {(-1,-1,3), (1,-1,3), (0,1,3)} in an order whose geometric normal is
  still (0,0,-1), shading normals (0,0,-1) (inverse transpose of the
  mirror leaves them unchanged), uvs following their vertices.
-->
<scene>
  <sceneGraphNode>
    <transformation><scale scale="-1 1 1"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.5"/></diffuse></material>
      <triangle>
        <vertex v="1 -1 3" n="0 0 -1" t="0 0"/>
        <vertex v="-1 -1 3" n="0 0 -1" t="1 0"/>
        <vertex v="0 1 3" n="0 0 -1" t="0.5 1"/>
      </triangle>
    </triangleMesh>
  </sceneGraphNode>
</scene>
