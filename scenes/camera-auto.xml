<!--
  camera-auto.xml: camera auto="true". The eye is given inside the scene's
  bounding box, so it must be moved backwards along the view direction
  (negative t) until all eight corners of the world bounding box are in
  front of it and inside both the horizontal and the vertical field of view
  (a tight fit: the extreme corner touches the image border). view and up
  are not perpendicular; up only fixes the roll. Non-square image
  (width 192, height 108), so the horizontal fov is wider than fov.
-->
<scene>
  <camera eye="0.5 1 0" view="0 -0.5 -1" up="0 1 0" fov="50" width="192" height="108" auto="true"/>
  <light type="directional" direction="-1 -3 -2" power="3"/>
  <material id="grey"><diffuse><albedo value="0.6"/></diffuse></material>

  <sceneGraphNode>
    <material ref="grey"/>
    <sceneGraphNode>
      <transformation><translation offset="-3 0 -2"/></transformation>
      <triangleMesh id="box">
        <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
        <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
        <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
        <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
        <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
        <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
      </triangleMesh>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><translation offset="3 1 2"/><scale scale="1 3 1"/></transformation>
      <triangleMesh ref="box"/>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><translation offset="0 0 0"/><rotationX angle="60"/></transformation>
      <triangleMesh filename="assets/torus.obj"/>
    </sceneGraphNode>
  </sceneGraphNode>
</scene>
