<!--
  vertex-forms: the four vertex forms, one triangle each: v; v t; v n;
  v n t (attribute order does not matter: the last one is written t n v).
  One mesh may mix the forms across its faces (only within a face must
  they agree). A textured face needs uvs, so the checker-textured mesh
  holds the two triangles with t and the grey mesh the two without.
  Vertex normals need not be unit length. Expected: no error, no warning.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="-2 -1 4"/><vertex v="-4 -1 4"/><vertex v="-3 1 4"/></triangle>
    <triangle><vertex v="0 -1 4" n="0 0 -1"/><vertex v="-2 -1 4" n="0 0 -1"/><vertex v="-1 1 4" n="0 0 -1"/></triangle>
  </triangleMesh>
  <triangleMesh>
    <material><diffuse><albedo><texture filename="../../../scenes/assets/checker.png"/></albedo></diffuse></material>
    <triangle><vertex v="2 -1 4" t="0 0"/><vertex v="0 -1 4" t="1 0"/><vertex v="1 1 4" t="0.5 1"/></triangle>
    <triangle>
      <vertex v="4 -1 4" n="0.2 0 -1" t="0 0"/>
      <vertex v="2 -1 4" n="-0.2 0 -1" t="1 0"/>
      <vertex t="0.5 1" n="0 0.2 -1" v="3 1 4"/>
    </triangle>
  </triangleMesh>
</scene>
