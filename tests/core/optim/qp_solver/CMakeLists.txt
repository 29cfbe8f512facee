romopt_add_test(NAME test_qp_goldfarb_idnani SOURCES qp_goldfarb_idnani_test.cpp LABELS optim qp)
# test_qp_alloc interposes malloc & co. to count allocations, which AddressSanitizer's own
# allocator does not allow (the binary crashes before main): not built under -fsanitize=address
# (scripts/sanitize.sh).
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize=[a-z,]*address")
  romopt_add_test(NAME test_qp_alloc SOURCES qp_alloc_test.cpp LABELS optim qp)
endif()
