<!--
  unknown-element: <sphere> is not an element of the format (primitives are
  triangles and polygons only). Error at line 7: unknown element `sphere`
  in `scene`, naming the elements allowed there.
-->
<scene>
  <sphere radius="1"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
