<!--
  comma-in-vector: numbers in a vector are separated by whitespace; a comma
  is an error. Error on the first vertex: `v="1,-1,3"`: comma in a vector
  (use spaces).
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <triangle><vertex v="1,-1,3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
