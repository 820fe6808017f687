<!--
  cornell-box.xml: the classic Cornell box (dimensions of the Cornell
  measurement data, walls made exactly planar and axis-aligned).
  Shows: inline <polygon> quads and <triangle>s, red/green/white diffuse walls,
  two boxes, an area light whose geometry is a small emitting quad just below
  the ceiling (facing down), the pathtracing renderer and the bvh intersector.
  Every quad is CCW seen from inside the room (front faces face the camera
  side of each wall). Light: radiance L = power / (pi A), A = 130 * 105, so
  power = pi * 13650 * (17, 12, 4) gives L = (17, 12, 4).
-->
<scene>
  <camera eye="278 273 -800" view="0 0 1" up="0 1 0" fov="39.3" width="256" height="256"/>
  <renderer type="pathtracing" samplesPerPixel="16"/>
  <intersector type="bvh"/>

  <material id="white"><diffuse><albedo value="0.73 0.71 0.68"/></diffuse></material>
  <material id="red"><diffuse><albedo value="0.63 0.065 0.05"/></diffuse></material>
  <material id="green"><diffuse><albedo value="0.14 0.45 0.091"/></diffuse></material>

  <triangleMesh id="room">
    <material ref="white"/>
    <!-- floor, y = 0, facing up -->
    <polygon>
      <vertex v="556 0 0"/> <vertex v="0 0 0"/> <vertex v="0 0 559.2"/> <vertex v="556 0 559.2"/>
    </polygon>
    <!-- ceiling, y = 548.8, facing down -->
    <polygon>
      <vertex v="556 548.8 0"/> <vertex v="556 548.8 559.2"/> <vertex v="0 548.8 559.2"/> <vertex v="0 548.8 0"/>
    </polygon>
    <!-- back wall, z = 559.2, facing the camera: two triangles -->
    <triangle>
      <vertex v="556 0 559.2"/> <vertex v="0 0 559.2"/> <vertex v="0 548.8 559.2"/>
    </triangle>
    <triangle>
      <vertex v="556 0 559.2"/> <vertex v="0 548.8 559.2"/> <vertex v="556 548.8 559.2"/>
    </triangle>
  </triangleMesh>

  <!-- left wall (x = 556; the camera looks along +z, so +x is on the left) -->
  <triangleMesh>
    <material ref="red"/>
    <polygon>
      <vertex v="556 0 0"/> <vertex v="556 0 559.2"/> <vertex v="556 548.8 559.2"/> <vertex v="556 548.8 0"/>
    </polygon>
  </triangleMesh>

  <!-- right wall, x = 0 -->
  <triangleMesh>
    <material ref="green"/>
    <polygon>
      <vertex v="0 0 559.2"/> <vertex v="0 0 0"/> <vertex v="0 548.8 0"/> <vertex v="0 548.8 559.2"/>
    </polygon>
  </triangleMesh>

  <!-- short box -->
  <triangleMesh>
    <material ref="white"/>
    <polygon> <vertex v="130 165 65"/> <vertex v="82 165 225"/> <vertex v="240 165 272"/> <vertex v="290 165 114"/> </polygon>
    <polygon> <vertex v="290 0 114"/> <vertex v="290 165 114"/> <vertex v="240 165 272"/> <vertex v="240 0 272"/> </polygon>
    <polygon> <vertex v="130 0 65"/> <vertex v="130 165 65"/> <vertex v="290 165 114"/> <vertex v="290 0 114"/> </polygon>
    <polygon> <vertex v="82 0 225"/> <vertex v="82 165 225"/> <vertex v="130 165 65"/> <vertex v="130 0 65"/> </polygon>
    <polygon> <vertex v="240 0 272"/> <vertex v="240 165 272"/> <vertex v="82 165 225"/> <vertex v="82 0 225"/> </polygon>
  </triangleMesh>

  <!-- tall box -->
  <triangleMesh>
    <material ref="white"/>
    <polygon> <vertex v="423 330 247"/> <vertex v="265 330 296"/> <vertex v="314 330 456"/> <vertex v="472 330 406"/> </polygon>
    <polygon> <vertex v="423 0 247"/> <vertex v="423 330 247"/> <vertex v="472 330 406"/> <vertex v="472 0 406"/> </polygon>
    <polygon> <vertex v="472 0 406"/> <vertex v="472 330 406"/> <vertex v="314 330 456"/> <vertex v="314 0 456"/> </polygon>
    <polygon> <vertex v="314 0 456"/> <vertex v="314 330 456"/> <vertex v="265 330 296"/> <vertex v="265 0 296"/> </polygon>
    <polygon> <vertex v="265 0 296"/> <vertex v="265 330 296"/> <vertex v="423 330 247"/> <vertex v="423 0 247"/> </polygon>
  </triangleMesh>

  <!-- the lamp: a 130 x 105 quad 0.1 below the ceiling, facing down -->
  <light type="area" power="7.29e5 5.15e5 1.72e5">
    <material><diffuse><albedo value="0.78"/></diffuse></material>
    <triangleMesh>
      <polygon>
        <vertex v="343 548.7 227"/> <vertex v="343 548.7 332"/> <vertex v="213 548.7 332"/> <vertex v="213 548.7 227"/>
      </polygon>
    </triangleMesh>
  </light>
</scene>
