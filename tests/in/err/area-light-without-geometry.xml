<!--
  area-light-without-geometry: an area light emits over its geometry; with
  no <triangleMesh>/<sceneGraphNode> child its area is 0 and its radiance
  power / (pi A) undefined. Error: area light without geometry. (My reading;
  SEMANTICS does not say. It could also be a warning and a dropped light.)
-->
<scene>
  <light type="area" power="10"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
