<!-- empty-scene: <scene/> with nothing in it is valid: no geometry, no
     lights, all defaults; it renders a black 256 x 256 image. -->
<scene/>
