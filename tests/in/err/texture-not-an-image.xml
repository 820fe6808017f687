<!--
  texture-not-an-image: the texture file exists but is not an image (it is
  an OBJ text file). Error: cannot decode the image, naming the file.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo><texture filename="../../../scenes/assets/torus.obj"/></albedo></diffuse></material>
    <triangle><vertex v="1 -1 3" t="0 0"/><vertex v="-1 -1 3" t="1 0"/><vertex v="0 1 3" t="0.5 1"/></triangle>
  </triangleMesh>
</scene>
