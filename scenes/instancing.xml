<!--
  instancing.xml: a sceneGraphNode with an id ("table") defined once and
  placed several times through ref, each time under a different
  transformation and material.
  - The first placement (left, blue, turned 30 degrees) comes BEFORE the
    definition: a forward ref.
  - The definition itself (middle, red) is rendered where it stands.
  - Right: green, turned and scaled to 0.7.
  - On top of the middle table: an upside-down yellow copy.
  A ref element's own children would be ignored, so every placement is an
  anonymous wrapper node holding the transformation, the material binding
  and the ref. The table has no material of its own, so each copy takes the
  wrapper's (the nearest binding wins). Inside the table, one unit cube
  (triangleMesh id="cube") is re-used by ref for the four legs.
-->
<scene>
  <camera eye="0 2.6 6.5" view="0 -0.35 -1" fov="45" width="192" height="112"/>
  <light type="directional" direction="-1 -3 -2" power="2.5"/>
  <light type="point" position="2 4 4" power="200"/>

  <material id="red"><diffuse><albedo value="0.7 0.15 0.1"/></diffuse></material>
  <material id="green"><diffuse><albedo value="0.15 0.6 0.2"/></diffuse></material>
  <material id="blue"><diffuse><albedo value="0.1 0.25 0.7"/></diffuse></material>
  <material id="yellow"><diffuse><albedo value="0.8 0.7 0.1"/></diffuse></material>

  <triangleMesh>
    <material><diffuse><albedo value="0.6"/></diffuse></material>
    <polygon><vertex v="-5 0 -3"/> <vertex v="-5 0 3"/> <vertex v="5 0 3"/> <vertex v="5 0 -3"/></polygon>
  </triangleMesh>

  <!-- forward ref: "table" is defined below -->
  <sceneGraphNode>
    <transformation><translation offset="-2.3 0 0.3"/><rotationY angle="30"/></transformation>
    <material ref="blue"/>
    <sceneGraphNode ref="table"/>
  </sceneGraphNode>

  <!-- the definition: a 1.2 x 0.8 table top 0.8 high on four legs -->
  <sceneGraphNode>
    <material ref="red"/>
    <sceneGraphNode id="table">
      <sceneGraphNode>
        <transformation><translation offset="0 0.75 0"/><scale scale="1.2 0.1 0.8"/></transformation>
        <triangleMesh id="cube">
            <polygon><vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/></polygon>
            <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 -0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="-0.5 0.5 -0.5"/></polygon>
            <polygon><vertex v="-0.5 0.5 -0.5"/> <vertex v="-0.5 0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="0.5 0.5 -0.5"/></polygon>
            <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="-0.5 -0.5 0.5"/></polygon>
            <polygon><vertex v="-0.5 -0.5 0.5"/> <vertex v="0.5 -0.5 0.5"/> <vertex v="0.5 0.5 0.5"/> <vertex v="-0.5 0.5 0.5"/></polygon>
            <polygon><vertex v="-0.5 -0.5 -0.5"/> <vertex v="-0.5 0.5 -0.5"/> <vertex v="0.5 0.5 -0.5"/> <vertex v="0.5 -0.5 -0.5"/></polygon>
        </triangleMesh>
      </sceneGraphNode>
      <sceneGraphNode>
        <transformation><translation offset="0.5 0.35 0.3"/><scale scale="0.1 0.7 0.1"/></transformation>
        <triangleMesh ref="cube"/>
      </sceneGraphNode>
      <sceneGraphNode>
        <transformation><translation offset="-0.5 0.35 0.3"/><scale scale="0.1 0.7 0.1"/></transformation>
        <triangleMesh ref="cube"/>
      </sceneGraphNode>
      <sceneGraphNode>
        <transformation><translation offset="0.5 0.35 -0.3"/><scale scale="0.1 0.7 0.1"/></transformation>
        <triangleMesh ref="cube"/>
      </sceneGraphNode>
      <sceneGraphNode>
        <transformation><translation offset="-0.5 0.35 -0.3"/><scale scale="0.1 0.7 0.1"/></transformation>
        <triangleMesh ref="cube"/>
      </sceneGraphNode>
    </sceneGraphNode>
  </sceneGraphNode>

  <sceneGraphNode>
    <transformation><translation offset="2.3 0 0.3"/><rotationY angle="-20"/><scale scale="0.7"/></transformation>
    <material ref="green"/>
    <sceneGraphNode ref="table"/>
  </sceneGraphNode>

  <!-- upside down on the middle table: its top (0.7..0.8) rests on y = 0.8 -->
  <sceneGraphNode>
    <transformation><translation offset="0 1.6 0"/><rotationZ angle="180"/></transformation>
    <material ref="yellow"/>
    <sceneGraphNode ref="table"/>
  </sceneGraphNode>
</scene>
