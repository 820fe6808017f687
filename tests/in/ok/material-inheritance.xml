<!--
  material-inheritance: a <material> child of a node binds it to the node's
  geometry and is inherited by descendants; the nearest binding wins.
  Expected materials, by triangle (x position of its tip):
    A (x = -4): red    (inherited from the outer node)
    B (x = -2): green  (its own binding beats the inherited red)
    C (x =  0): red    (inherited through an unbound inner node)
    D (x =  2): blue   (own binding beats the inner node's green)
    E (x =  4): green  (inner node's binding beats the outer red)
  No default-material warning.
-->
<scene>
  <material id="red"><diffuse><albedo value="0.8 0 0"/></diffuse></material>
  <material id="green"><diffuse><albedo value="0 0.8 0"/></diffuse></material>
  <material id="blue"><diffuse><albedo value="0 0 0.8"/></diffuse></material>
  <sceneGraphNode>
    <material ref="red"/>
    <triangleMesh>
      <triangle><vertex v="-3.5 -0.5 10"/><vertex v="-4.5 -0.5 10"/><vertex v="-4 0.5 10"/></triangle>
    </triangleMesh>
    <triangleMesh>
      <material ref="green"/>
      <triangle><vertex v="-1.5 -0.5 10"/><vertex v="-2.5 -0.5 10"/><vertex v="-2 0.5 10"/></triangle>
    </triangleMesh>
    <sceneGraphNode>
      <triangleMesh>
        <triangle><vertex v="0.5 -0.5 10"/><vertex v="-0.5 -0.5 10"/><vertex v="0 0.5 10"/></triangle>
      </triangleMesh>
    </sceneGraphNode>
    <sceneGraphNode>
      <material ref="green"/>
      <triangleMesh>
        <material ref="blue"/>
        <triangle><vertex v="2.5 -0.5 10"/><vertex v="1.5 -0.5 10"/><vertex v="2 0.5 10"/></triangle>
      </triangleMesh>
      <triangleMesh>
        <triangle><vertex v="4.5 -0.5 10"/><vertex v="3.5 -0.5 10"/><vertex v="4 0.5 10"/></triangle>
      </triangleMesh>
    </sceneGraphNode>
  </sceneGraphNode>
</scene>
