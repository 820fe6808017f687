<!--
  scene-material-is-definition: a <material> directly under <scene> is a
  definition only; it binds nothing, even when it is the only material.
  The triangle has no binding, so it gets the default diffuse 0.5 with the
  default-material warning (the red material is not applied). Whether an
  unused material definition also warns is not specified.
-->
<scene>
  <material id="red"><diffuse><albedo value="0.8 0 0"/></diffuse></material>
  <triangleMesh>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
