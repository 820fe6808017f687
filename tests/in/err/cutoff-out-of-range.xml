<!--
  cutoff-out-of-range: a spot light's cutoff is a half-angle in (0, 180].
  Two errors, both reported: cutoff="0" (excluded) and cutoff="181".
-->
<scene>
  <light type="spot" position="0 2 0" direction="0 -1 1" power="10" cutoff="0"/>
  <light type="spot" position="0 2 0" direction="0 -1 1" power="10" cutoff="181"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
