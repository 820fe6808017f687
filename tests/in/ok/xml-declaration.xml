<?xml version="1.0" encoding="UTF-8"?>
<!--
  xml-declaration: an XML declaration (which must come first, before this
  comment), comments between elements, and a non-ASCII UTF-8 comment
  (ÄÖÜ é ✓) are fine. Expected: no error, no warning.
-->
<scene>
  <!-- a comment before the mesh -->
  <triangleMesh>
    <!-- a comment inside the mesh -->
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
