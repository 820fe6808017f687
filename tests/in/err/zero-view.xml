<!--
  zero-view: `view` is a direction and is normalised; a zero vector has no
  direction. Error: view="0 0 0" on `camera`. (Implied by w = normalize(view);
  not stated in SEMANTICS.)
-->
<scene>
  <camera view="0 0 0"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
