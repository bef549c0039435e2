<!-- LIBERO-10 living room 1 (task 7): basket, alphabet soup, cream cheese, tomato sauce, ketchup -->
<mujoco model="libero10_living_room_1">
  <compiler angle="radian" autolimits="true"/>
  <include file="../../rooms/living_room.xml"/>
  <include file="../../rooms/object_defaults.xml"/>
  <include file="../../robots/panda.xml"/>
  <include file="../../objects/libero/basket.xml"/>
  <include file="../../objects/libero/alphabet_soup.xml"/>
  <include file="../../objects/libero/cream_cheese.xml"/>
  <include file="../../objects/libero/tomato_sauce.xml"/>
  <include file="../../objects/libero/ketchup.xml"/>
</mujoco>
