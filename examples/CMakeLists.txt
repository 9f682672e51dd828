# Examples (host). batdeck-demo: examples/demo/*.cpp -> build/<preset>/examples/batdeck-demo
set(BATDECK_EXAMPLE_LIBRARY batdeck_host)

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/demo")
    file(GLOB BATDECK_DEMO_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/demo/*.cpp")
    list(SORT BATDECK_DEMO_SOURCES)
    if(BATDECK_DEMO_SOURCES)
        add_executable(batdeck-demo ${BATDECK_DEMO_SOURCES})
        target_link_libraries(batdeck-demo PRIVATE ${BATDECK_EXAMPLE_LIBRARY})
        batdeck_set_warnings(batdeck-demo)
        batdeck_set_sanitizers(batdeck-demo)
    endif()
endif()

