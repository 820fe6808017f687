<!--
  up-parallel-view: `up` parallel to `view` leaves the camera's roll
  undefined. Error: view="0 2 0" is parallel to the default up 0 1 0.
-->
<scene>
  <camera view="0 2 0"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
