<!--
  obj-plus-inline: a triangleMesh with both a filename (an OBJ file, path
  relative to this file's folder) and inline geometry keeps both: the
  torus's 480 quads (960 triangles, with normals and uvs) plus one inline
  triangle (flat, no uvs) = 961 triangles, all with the mesh's material
  and transformation (translation 0 0 5).
-->
<scene>
  <triangleMesh filename="../../../scenes/assets/torus.obj">
    <transformation><translation offset="0 0 5"/></transformation>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 -2"/><vertex v="-1 -1 -2"/><vertex v="0 1 -2"/></triangle>
  </triangleMesh>
</scene>
