<!--
  explicit-defaults: defaults.xml with every default written out (camera,
  renderer, intersector; boolean "false" spelt out). Must compile to the
  same scene as defaults.xml, with the same single default-material warning.
-->
<scene>
  <camera eye="0.0 0.0 0.0" view="0.0 0.0 1.0" up="0.0 1.0 0.0" fov="60" width="256" height="256" auto="false"/>
  <renderer type="raycasting"/>
  <intersector type="bvh"/>
  <triangleMesh>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
