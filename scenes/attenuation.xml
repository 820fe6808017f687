<!--
  attenuation.xml: non-default attenuation att(d) = a0 + a1 d + a2 d^2 on the
  three light types that have it, each over its own part of a floor.
  Left:   spot, attenuation="1 0 0": constant, no falloff with distance.
  Middle: point, attenuation="0 1 0": falls off as 1/d.
  Right:  area, attenuation="0.5 0 1": like 1/d^2 but bounded near the lamp.
  (The default "0 0 1" is the physical inverse square law.)
  The area lamp has no <material>: it emits but reflects nothing.
-->
<scene>
  <camera eye="0 4 7" view="0 -0.6 -1" fov="45" width="192" height="128"/>
  <renderer type="pathtracing" samplesPerPixel="16" directOnly="true"/>

  <light type="spot" position="-3 1.5 0" direction="0 -1 0" cutoff="35" power="12.57" attenuation="1 0 0"/>
  <light type="point" position="0 1.5 0" power="12.57" attenuation="0 1 0"/>
  <light type="area" power="6" attenuation="0.5 0 1">
    <triangleMesh>
      <polygon><vertex v="2.75 1.5 -0.25"/> <vertex v="3.25 1.5 -0.25"/> <vertex v="3.25 1.5 0.25"/> <vertex v="2.75 1.5 0.25"/></polygon>
    </triangleMesh>
  </light>

  <triangleMesh>
    <material><diffuse><albedo value="0.8"/></diffuse></material>
    <polygon><vertex v="-5 0 -3"/> <vertex v="-5 0 3"/> <vertex v="5 0 3"/> <vertex v="5 0 -3"/></polygon>
  </triangleMesh>
</scene>
