<!--
  missing-obj: the OBJ file does not exist (relative to this file's folder).
  Error: cannot read `does-not-exist.obj`, naming the resolved path.
-->
<scene>
  <triangleMesh filename="does-not-exist.obj">
    <material><diffuse><albedo value="0.5"/></diffuse></material>
  </triangleMesh>
</scene>
