<!--
  attribute-of-other-light-type: `cutoff` is defined for spot lights only,
  not for a point light. Error: attribute `cutoff` not allowed on
  `light type="point"` (my reading: attributes of another light type are
  unknown attributes for this one, so strict parsing rejects them).
-->
<scene>
  <light type="point" position="0 2 0" power="10" cutoff="30"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
