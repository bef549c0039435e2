<!-- LIBERO-10 living room 5 (task 4): two plates and three mugs -->
<mujoco model="libero10_living_room_5">
  <compiler angle="radian" autolimits="true"/>
  <include file="../../rooms/living_room.xml"/>
  <include file="../../rooms/object_defaults.xml"/>
  <include file="../../robots/panda.xml"/>
  <include file="../../objects/libero/plate_1.xml"/>
  <include file="../../objects/libero/plate_2.xml"/>
  <include file="../../objects/libero/porcelain_mug.xml"/>
  <include file="../../objects/libero/white_yellow_mug.xml"/>
  <include file="../../objects/libero/red_coffee_mug.xml"/>
</mujoco>
