<!--
  not-utf8: the file must be UTF-8. The id below is "caf" followed by
  the single byte 0xE9 (Latin-1 e-acute), which is not valid UTF-8.
  Error: invalid UTF-8 at line 7 (not a silently mangled id).
-->
<scene>
  <sceneGraphNode id="café">
    <triangleMesh><material><diffuse><albedo value="0.5"/></diffuse></material><triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle></triangleMesh>
  </sceneGraphNode>
</scene>
