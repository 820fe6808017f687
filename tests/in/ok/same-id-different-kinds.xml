<!--
  same-id-different-kinds: ids live in one namespace per element kind, so
  a sceneGraphNode, a triangleMesh, a material, a diffuse and a phong may
  all be called "thing" without a duplicate-id error, and each ref finds
  the element of its own kind. Expected: no error, no warning. Geometry:
  the triangleMesh "thing" where it stands (z = 3), and inside the node
  "thing" once more through the mesh ref (z = 4): 2 triangles, plus 2 more
  from the ref to the node (z = 5 and z = 6): 4 triangles, all bound to
  the material "thing" (diffuse "thing" + phong "thing").
-->
<scene>
  <material id="thing">
    <diffuse id="thing"><albedo value="0.4"/></diffuse>
    <phong id="thing"><albedo value="0.2"/><sharpness value="10"/></phong>
  </material>
  <sceneGraphNode id="thing">
    <material ref="thing"/>
    <triangleMesh id="thing"><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
    <sceneGraphNode>
      <transformation><translation offset="0 0 1"/></transformation>
      <triangleMesh ref="thing"/>
    </sceneGraphNode>
  </sceneGraphNode>
  <sceneGraphNode>
    <transformation><translation offset="0 0 2"/></transformation>
    <sceneGraphNode ref="thing"/>
  </sceneGraphNode>
</scene>
