<!--
  external-entity: a DOCTYPE with an external entity that would read a file
  from the disk (XXE). Error: DTD not allowed; the file must not be read.
-->
<!DOCTYPE scene [
  <!ENTITY secret SYSTEM "file:///etc/passwd">
]>
<scene>
  <camera fov="&secret;"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
