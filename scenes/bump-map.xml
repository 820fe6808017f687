<!--
  bump-map.xml: shadingFrameTransform type="bumpMap" with scale and channel.
  height.png holds domes in its red channel and vertical ridges in its green
  channel. Left quad: channel="1" (green: ridges). Right quad: channel left
  at its default 0 (red: domes). Both use scale="0.05": h = 0.05 * texel,
  in scene units, on 2 x 2 quads (one texel = 2/64 units). Lit by a grazing
  point light from the upper left.
-->
<scene>
  <camera eye="0 0 3.2" view="0 0 -1" fov="40" width="192" height="96"/>
  <light type="point" position="-3 2 1.5" power="300"/>

  <triangleMesh>
    <material>
      <shadingFrameTransform type="bumpMap" scale="0.05" channel="1">
        <texture type="bilinear" filename="assets/height.png"/>
        <diffuse><albedo value="0.7"/></diffuse>
      </shadingFrameTransform>
    </material>
    <polygon>
      <vertex v="-2.1 -1 0" t="0 0"/> <vertex v="-0.1 -1 0" t="1 0"/> <vertex v="-0.1 1 0" t="1 1"/> <vertex v="-2.1 1 0" t="0 1"/>
    </polygon>
  </triangleMesh>

  <triangleMesh>
    <material>
      <shadingFrameTransform type="bumpMap" scale="0.05">
        <texture type="bilinear" filename="assets/height.png"/>
        <diffuse><albedo value="0.7"/></diffuse>
      </shadingFrameTransform>
    </material>
    <polygon>
      <vertex v="0.1 -1 0" t="0 0"/> <vertex v="2.1 -1 0" t="1 0"/> <vertex v="2.1 1 0" t="1 1"/> <vertex v="0.1 1 0" t="0 1"/>
    </polygon>
  </triangleMesh>
</scene>
