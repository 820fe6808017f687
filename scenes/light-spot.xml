<!--
  light-spot.xml: two spot lights on a floor with a box.
  Left (warm): cutoff="20" (half-angle, degrees) and sharpness="8"
  (I = power / (4 pi) cos^8 inside the cone): a small soft-edged disc.
  Right (cool): cutoff and sharpness left at their defaults (45, 0): a wide
  cone with a hard edge. Both aim straight down-ish from height 4.
-->
<scene>
  <camera eye="0 3 7" view="0 -0.45 -1" fov="40" width="160" height="120"/>
  <light type="spot" position="-1.5 4 0" direction="0 -1 0" power="600 450 300" cutoff="20" sharpness="8"/>
  <light type="spot" position="1.5 4 0" direction="0 -1 -0.1" power="150 200 300"/>

  <triangleMesh>
    <material><diffuse><albedo value="0.8"/></diffuse></material>
    <polygon><vertex v="-4 0 -3"/> <vertex v="-4 0 3"/> <vertex v="4 0 3"/> <vertex v="4 0 -3"/></polygon>
  </triangleMesh>

  <sceneGraphNode>
    <transformation><translation offset="1.5 0.4 0"/><scale scale="0.8"/></transformation>
    <triangleMesh>
      <material><diffuse><albedo value="0.7 0.7 0.2"/></diffuse></material>
      <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
      <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
    </triangleMesh>
  </sceneGraphNode>
</scene>
