<!--
  two-cameras: at most one <camera>. Error at the second camera (line 6).
-->
<scene>
  <camera fov="40"/>
  <camera fov="50"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
