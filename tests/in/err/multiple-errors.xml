<!--
  multiple-errors: three independent errors; all three must be reported in
  one run, in document order:
    1. line 9:  unknown attribute `fvo` on `camera` (did you mean `fov`?)
    2. line 11: `inf` is not a finite number (`offset` of `translation`)
    3. line 14: vertex `v` has 2 numbers, expected 1 or 3
-->
<scene>
  <camera fvo="45"/>
  <sceneGraphNode>
    <transformation><translation offset="0 inf 0"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.5"/></diffuse></material>
      <triangle><vertex v="1 -1 3"/><vertex v="-1 -1"/><vertex v="0 1 3"/></triangle>
    </triangleMesh>
  </sceneGraphNode>
</scene>
