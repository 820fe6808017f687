<!--
  transformations.xml: every transformation element, on an extruded letter F
  (a concave polygon front and back, so it is chiral: a mirror image shows).
  The mesh is defined once (triangleMesh id="F") and re-used by ref; all
  eight copies inherit the material bound to the root node.
  Top row, left to right:    reference; rotationX 40; rotationY 50;
                             rotationZ 30.
  Bottom row, left to right: rotation 45 about axis 1 1 0 (normalised);
                             rotation 30 with the default axis 0 0 1 (must
                             match rotationZ 30 above it);
                             two <transformation> children (translation,
                             then scale 1.5 0.6 1) and a nested node with
                             rotationZ -15: world = parent * local;
                             scale -1 1 1: a mirrored F (det < 0), whose
                             front faces must still face the camera.
  Inside one <transformation> the children multiply left to right, so in
  translation * rotationX the rotation acts on the points first.
-->
<scene>
  <camera eye="0 0 5.5" view="0 0 -1" up="0 1 0" fov="40" width="192" height="128"/>
  <light type="directional" direction="-0.3 -0.4 -1" power="3"/>

  <sceneGraphNode id="root">
    <material><diffuse><albedo value="0.8 0.5 0.2"/></diffuse></material>

    <sceneGraphNode>
      <transformation><translation offset="-2.4 0.9 0"/></transformation>
      <triangleMesh id="F">
        <!-- front (z = +0.1) and back: the concave F outline -->
        <polygon><vertex v="-0.325 -0.5 0.1"/> <vertex v="-0.075 -0.5 0.1"/> <vertex v="-0.075 -0.05 0.1"/> <vertex v="0.225 -0.05 0.1"/> <vertex v="0.225 0.15 0.1"/> <vertex v="-0.075 0.15 0.1"/> <vertex v="-0.075 0.3 0.1"/> <vertex v="0.325 0.3 0.1"/> <vertex v="0.325 0.5 0.1"/> <vertex v="-0.325 0.5 0.1"/></polygon>
        <polygon><vertex v="-0.325 0.5 -0.1"/> <vertex v="0.325 0.5 -0.1"/> <vertex v="0.325 0.3 -0.1"/> <vertex v="-0.075 0.3 -0.1"/> <vertex v="-0.075 0.15 -0.1"/> <vertex v="0.225 0.15 -0.1"/> <vertex v="0.225 -0.05 -0.1"/> <vertex v="-0.075 -0.05 -0.1"/> <vertex v="-0.075 -0.5 -0.1"/> <vertex v="-0.325 -0.5 -0.1"/></polygon>
        <!-- sides -->
        <polygon><vertex v="-0.325 -0.5 -0.1"/> <vertex v="-0.075 -0.5 -0.1"/> <vertex v="-0.075 -0.5 0.1"/> <vertex v="-0.325 -0.5 0.1"/></polygon>
        <polygon><vertex v="-0.075 -0.5 -0.1"/> <vertex v="-0.075 -0.05 -0.1"/> <vertex v="-0.075 -0.05 0.1"/> <vertex v="-0.075 -0.5 0.1"/></polygon>
        <polygon><vertex v="-0.075 -0.05 -0.1"/> <vertex v="0.225 -0.05 -0.1"/> <vertex v="0.225 -0.05 0.1"/> <vertex v="-0.075 -0.05 0.1"/></polygon>
        <polygon><vertex v="0.225 -0.05 -0.1"/> <vertex v="0.225 0.15 -0.1"/> <vertex v="0.225 0.15 0.1"/> <vertex v="0.225 -0.05 0.1"/></polygon>
        <polygon><vertex v="0.225 0.15 -0.1"/> <vertex v="-0.075 0.15 -0.1"/> <vertex v="-0.075 0.15 0.1"/> <vertex v="0.225 0.15 0.1"/></polygon>
        <polygon><vertex v="-0.075 0.15 -0.1"/> <vertex v="-0.075 0.3 -0.1"/> <vertex v="-0.075 0.3 0.1"/> <vertex v="-0.075 0.15 0.1"/></polygon>
        <polygon><vertex v="-0.075 0.3 -0.1"/> <vertex v="0.325 0.3 -0.1"/> <vertex v="0.325 0.3 0.1"/> <vertex v="-0.075 0.3 0.1"/></polygon>
        <polygon><vertex v="0.325 0.3 -0.1"/> <vertex v="0.325 0.5 -0.1"/> <vertex v="0.325 0.5 0.1"/> <vertex v="0.325 0.3 0.1"/></polygon>
        <polygon><vertex v="0.325 0.5 -0.1"/> <vertex v="-0.325 0.5 -0.1"/> <vertex v="-0.325 0.5 0.1"/> <vertex v="0.325 0.5 0.1"/></polygon>
        <polygon><vertex v="-0.325 0.5 -0.1"/> <vertex v="-0.325 -0.5 -0.1"/> <vertex v="-0.325 -0.5 0.1"/> <vertex v="-0.325 0.5 0.1"/></polygon>
      </triangleMesh>
    </sceneGraphNode>

    <sceneGraphNode>
      <transformation><translation offset="-0.8 0.9 0"/><rotationX angle="40"/></transformation>
      <triangleMesh ref="F"/>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><translation offset="0.8 0.9 0"/><rotationY angle="50"/></transformation>
      <triangleMesh ref="F"/>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><translation offset="2.4 0.9 0"/><rotationZ angle="30"/></transformation>
      <triangleMesh ref="F"/>
    </sceneGraphNode>

    <sceneGraphNode>
      <transformation><translation offset="-2.4 -0.9 0"/><rotation angle="45" axis="1 1 0"/></transformation>
      <triangleMesh ref="F"/>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><translation offset="-0.8 -0.9 0"/><rotation angle="30"/></transformation>
      <triangleMesh ref="F"/>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><translation offset="0.8 -0.9 0"/></transformation>
      <transformation><scale scale="1.5 0.6 1"/></transformation>
      <sceneGraphNode>
        <transformation><rotationZ angle="-15"/></transformation>
        <triangleMesh ref="F"/>
      </sceneGraphNode>
    </sceneGraphNode>
    <sceneGraphNode>
      <transformation><translation offset="2.4 -0.9 0"/><scale scale="-1 1 1"/></transformation>
      <triangleMesh ref="F"/>
    </sceneGraphNode>
  </sceneGraphNode>
</scene>
