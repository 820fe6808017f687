<!--
  spp-out-of-range: samplesPerPixel must be in 1..=65536. Error:
  samplesPerPixel="0" on the pathtracing renderer.
-->
<scene>
  <renderer type="pathtracing" samplesPerPixel="0"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
