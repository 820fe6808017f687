<!--
  energy-gain: the albedos of a sum exceed 1 (diffuse 0.8 + phong 0.5 = 1.3
  in every channel), so the material can reflect more light than it
  receives. This is allowed, with one warning. Nothing else is wrong.
-->
<scene>
  <triangleMesh>
    <material>
      <diffuse><albedo value="0.8"/></diffuse>
      <phong><albedo value="0.5"/><sharpness value="20"/></phong>
    </material>
    <triangle><vertex v="1 -1 3"/><vertex v="-1 -1 3"/><vertex v="0 1 3"/></triangle>
  </triangleMesh>
</scene>
