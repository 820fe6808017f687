<!--
  polygon-concave: ear clipping of a concave polygon. An L shape (the square
  [0,2] x [0,2] minus [1,2] x [1,2]) in the plane z = 5, CCW seen from the
  camera at the origin (front faces -z), listed so that vertex 0, (2,0),
  cannot see the whole polygon: a fan from it would make (2,0) (0,2) (1,2),
  which covers part of the missing square, e.g. the point (1.2, 1.5, 5).
  Expected: 4 triangles, total area 3, all with geometric normal (0,0,-1),
  none overlapping the open square (1,2) x (1,2).
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <polygon>
      <vertex v="2 0 5"/> <vertex v="0 0 5"/> <vertex v="0 2 5"/>
      <vertex v="1 2 5"/> <vertex v="1 1 5"/> <vertex v="2 1 5"/>
    </polygon>
  </triangleMesh>
</scene>
