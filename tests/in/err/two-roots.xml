<!--
  two-roots: XML allows one root element only; a second <scene> after the
  first is not well-formed. Error: content after the root element.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
<scene/>
