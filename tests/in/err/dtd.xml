<!--
  dtd: a DOCTYPE with an internal entity (usable for an entity-expansion
  "billion laughs" attack). No DTD is allowed. Error: DTD not allowed, even
  though this one is harmless.
-->
<!DOCTYPE scene [
  <!ENTITY grey "0.5">
]>
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="&grey;"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
