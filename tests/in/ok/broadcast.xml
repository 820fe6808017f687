<!--
  broadcast: a vec3d/color with one value means that value three times, a
  vec2d with one value means it twice: scale="2" is 2 2 2, value="0.5" is
  0.5 0.5 0.5, power="10" is 10 10 10, position="0" and v="0" are 0 0 0,
  t="0.5" is 0.5 0.5. Expected baked triangle (scale acts first, then the
  translation): (0,0,3), (-2,0,3), (0,2,3), every vertex with t = (0.5, 0.5).
-->
<scene>
  <light type="point" position="0" power="10"/>
  <sceneGraphNode>
    <transformation><translation offset="0 0 3"/><scale scale="2"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.5"/></diffuse></material>
      <triangle><vertex v="0" t="0.5"/><vertex v="-1 0 0" t="0.5"/><vertex v="0 1 0" t="0.5"/></triangle>
    </triangleMesh>
  </sceneGraphNode>
</scene>
