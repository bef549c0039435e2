<!-- LIBERO-10 living room 6 (task 6): a plate, two mugs and the chocolate pudding; the table region right of the plate -->
<mujoco model="libero10_living_room_6">
  <compiler angle="radian" autolimits="true"/>
  <include file="../../rooms/living_room.xml"/>
  <include file="../../rooms/object_defaults.xml"/>
  <include file="../../robots/panda.xml"/>
  <include file="../../objects/libero/plate.xml"/>
  <include file="../../objects/libero/porcelain_mug.xml"/>
  <include file="../../objects/libero/chocolate_pudding.xml"/>
  <include file="../../objects/libero/red_coffee_mug.xml"/>
  <worldbody>
    <!-- table region right of the plate: (.10, .05, .20, .15), half-height 0.007 at the top -->
    <site name="plate_right_region" type="box" pos="0.15 0.10 0.41" size="0.05 0.05 0.007" rgba="0 0 1 0.15" group="4"/>
  </worldbody>
</mujoco>
