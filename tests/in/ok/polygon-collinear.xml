<!--
  polygon-collinear: a convex polygon with a redundant vertex in the middle
  of its bottom edge (0 0 5, 1 0 5 and 2 0 5 are collinear): the 2 x 2
  square. Ear clipping must not emit a zero-area triangle for the straight
  vertex, so no degenerate-triangle warning is expected; the kept triangles
  cover area 4 and face -z.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <polygon>
      <vertex v="2 0 5"/> <vertex v="1 0 5"/> <vertex v="0 0 5"/> <vertex v="0 2 5"/> <vertex v="2 2 5"/>
    </polygon>
  </triangleMesh>
</scene>
