<!--
  zero-power-light: a light whose power is 0 is dropped with a warning. The
  spot light (power="0", broadcast to 0 0 0) is dropped; the point light
  is kept. Expected: one warning, one light in the blob.
-->
<scene>
  <light type="spot" position="0 2 0" direction="0 -1 1" power="0"/>
  <light type="point" position="0 2 0" power="50"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
