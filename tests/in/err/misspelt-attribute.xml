<!--
  misspelt-attribute: `atenuation` on a point light is a misspelling (and not
  the accepted alias `attenutation`). Error: unknown attribute `atenuation`
  on `light`, did you mean `attenuation`?
-->
<scene>
  <light type="point" position="0 2 0" power="10" atenuation="1 0 0"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
