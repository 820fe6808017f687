<!--
  root-not-scene: the whole scene must be inside a <scene> element. Error:
  root element is `world`, expected `scene`.
-->
<world>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</world>
