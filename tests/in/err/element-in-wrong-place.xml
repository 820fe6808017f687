<!--
  element-in-wrong-place: <light> is an element of the format but not a
  child of <sceneGraphNode> (lights live directly under <scene>). Error at
  the light: element `light` not allowed in `scene > sceneGraphNode`.
-->
<scene>
  <sceneGraphNode>
    <light type="point" position="0 2 0" power="10"/>
    <triangleMesh>
      <material><diffuse><albedo value="0.5"/></diffuse></material>
      <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
    </triangleMesh>
  </sceneGraphNode>
</scene>
