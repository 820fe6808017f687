<!--
  obj-mesh.xml: a triangleMesh loaded from an OBJ file (filename, relative to
  this file's folder): assets/torus.obj, 30 x 16 quads with per-vertex
  normals (smooth shading) and texture coordinates (shown by an 8 x 8
  checker albedo that wraps once around the ring and once around the tube).
  The mesh's own <transformation> lifts and tilts it.
-->
<scene>
  <camera eye="0 2 5" view="0 -0.4 -1" fov="40" width="160" height="120"/>
  <light type="point" position="-2 4 3" power="500"/>

  <triangleMesh>
    <material><diffuse><albedo value="0.6"/></diffuse></material>
    <polygon><vertex v="-4 0 -3"/> <vertex v="-4 0 3"/> <vertex v="4 0 3"/> <vertex v="4 0 -3"/></polygon>
  </triangleMesh>

  <triangleMesh filename="assets/torus.obj">
    <transformation><translation offset="0 1.15 0"/><rotationX angle="50"/></transformation>
    <material>
      <diffuse><albedo><texture type="nearest" filename="assets/checker.png"/></albedo></diffuse>
    </material>
  </triangleMesh>
</scene>
