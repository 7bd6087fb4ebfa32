# The project's generated robot models: robots/<name>.urdf -> include/hudor/robots/<name>.hpp.
set(HUDOR_ROBOTS kinova_j2n6s300 allegro_hand_right jaco_allegro)
set(HUDOR_ROBOT_kinova_j2n6s300_CLASS KinovaJ2n6s300)
set(HUDOR_ROBOT_kinova_j2n6s300_TIPS j2n6s300_end_effector)
set(HUDOR_ROBOT_allegro_hand_right_CLASS AllegroHandRight)
set(HUDOR_ROBOT_allegro_hand_right_TIPS index_tip,middle_tip,ring_tip,thumb_tip)
set(HUDOR_ROBOT_jaco_allegro_CLASS JacoAllegro)
set(HUDOR_ROBOT_jaco_allegro_TIPS index_tip,middle_tip,ring_tip,thumb_tip)
